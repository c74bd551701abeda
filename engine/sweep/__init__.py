"""engine/sweep."""
