"""Slow, obvious implementations used only by the tests (the fast code is tested against them)."""
