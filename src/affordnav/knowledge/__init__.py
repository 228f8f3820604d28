"""The knowledge base: what affordnav knows of the domain, read from ``ontology/`` and ``shapes/``.

Object types, affordances, cost profiles, efforts, labels, the SWRL rules and the SHACL shapes
all come from the TBox and the shapes file; nothing here is a domain constant.
"""
