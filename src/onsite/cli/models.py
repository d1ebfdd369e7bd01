"""`onsite models`: the language-model backends."""
