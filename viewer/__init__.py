"""viewer: the browser debugger (being built)."""
