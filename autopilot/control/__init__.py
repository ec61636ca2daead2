"""Controllers: pure objects (gains in, command out)."""
