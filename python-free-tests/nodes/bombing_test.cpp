// Tests for issue 4's bombing work; filled in by its own change.
