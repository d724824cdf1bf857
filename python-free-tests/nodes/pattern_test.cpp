// Tests for issue 4's pattern work; filled in by its own change.
