"""Writing files safely, for every layer that writes: atomic commits of one or several files
(``atomic.py``) and the Protégé catalog beside every ``.owl`` affordnav writes
(``catalog.py``)."""
