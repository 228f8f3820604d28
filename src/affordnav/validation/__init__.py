"""SHACL validation of a scene ABox: pyshacl (the reference) and the native engine."""
