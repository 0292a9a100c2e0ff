"""maps: map formats, the paper's experiment maps and generators (being built)."""
