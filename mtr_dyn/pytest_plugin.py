"""pytest plugin (entry point ``pytest11``): the cross-check of a user's robots as test
items. Placeholder until issue 13's plugin lands: it registers nothing."""
