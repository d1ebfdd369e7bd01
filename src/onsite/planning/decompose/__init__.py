"""Decomposition: an instruction into retrieval subtasks, by the lexicon or, for a request that
names no object, by inference from the robots' knowledge and a language model."""
