// Tests for issue 4's color work; filled in by its own change.
