"""Reading user input, bounded before it starts.

Every file affordnav reads on a user's behalf — a scene (RDF/XML or JSON), its ROS map YAML
and PGM, a SPARQL ``.rq`` file, a TBox — comes through this package:

- ``files``: only regular files are opened (a FIFO, device or socket is refused before it is
  opened, also behind a symbolic link), the size is checked before reading and the read
  itself stops at the limit; each file read is entered in the command's ledger.
- ``ledger``: which files the running command has read, so that none of its outputs can
  replace one (``affordnav.writing.atomic`` asks it before every write).
- ``yaml``: YAML without aliases, with bounded nesting, keys and integers.
- ``rdfxml``: RDF/XML screened for DTD tricks and oversized structure before rdflib parses
  it, with literals bounded; one-line errors.

Everything raises :class:`affordnav.errors.SceneError` (exit code 2) naming the file.
"""

from affordnav.inputs.files import read_input, read_input_text
from affordnav.inputs.ledger import Ledger, command_ledger

__all__ = ["Ledger", "command_ledger", "read_input", "read_input_text"]
