"""pytest plugin (placeholder until the property suite lands): registered via ``pytest11``."""
