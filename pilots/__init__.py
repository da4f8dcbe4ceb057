"""Human-pilot models (see ``pilots.base`` for how to add one)."""
