# Examples, one idea per file.
