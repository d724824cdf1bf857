// Tests for issue 4's cellular work; filled in by its own change.
