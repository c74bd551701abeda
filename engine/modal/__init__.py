"""engine/modal."""
