// Tests for issue 4's solid work; filled in by its own change.
