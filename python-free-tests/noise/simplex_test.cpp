// Tests for issue 4's simplex work; filled in by its own change.
