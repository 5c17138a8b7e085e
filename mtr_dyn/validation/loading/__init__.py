"""How the check loads a model into each engine: the request, and one loader per engine and source
kind."""
