// Tests for issue 4's value work; filled in by its own change.
