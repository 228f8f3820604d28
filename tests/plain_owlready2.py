"""Load ontology files with plain owlready2 and run HermiT and Pellet: no affordnav import.

Run as a program by tests/test_plain_owlready2.py (a fresh interpreter, so nothing of
affordnav can be loaded or patched):

    python tests/plain_owlready2.py JAVA ONTOLOGY_DIR GROUP [GROUP ...]

Each GROUP is a ``|``-separated list of files loaded into one fresh ``owlready2.World()``
(imports resolved through ``onto_path`` = ONTOLOGY_DIR, as the owlready2 manual says). For
each group and reasoner it prints ``<reasoner> consistent <files>`` or
``<reasoner> INCONSISTENT <files>`` or ``<reasoner> ERROR <files>: <message>``, and at the end
``affordnav imported: False``.
"""

import sys

import owlready2


def run(reasoner: str, files: list[str]) -> str:
    world = owlready2.World()
    try:
        for path in files:
            world.get_ontology("file://" + path).load()
        if reasoner == "hermit":
            owlready2.sync_reasoner(world, debug=0)
        else:
            owlready2.sync_reasoner_pellet(world, debug=0)
        bad = list(world.inconsistent_classes())
        return "consistent" if not bad else f"INCONSISTENT classes {bad}"
    except owlready2.OwlReadyInconsistentOntologyError:
        return "INCONSISTENT"
    except Exception as exc:  # report, do not hide: the test fails on it
        return "ERROR: " + " ".join(str(exc).split())[:300]
    finally:
        world.close()


def main() -> None:
    java, ontology_dir, *groups = sys.argv[1:]
    owlready2.JAVA_EXE = java
    owlready2.onto_path.append(ontology_dir)
    for group in groups:
        files = group.split("|")
        for reasoner in ("hermit", "pellet"):
            print(reasoner, run(reasoner, files), group, flush=True)
    print("affordnav imported:", any(m.split(".")[0] == "affordnav" for m in sys.modules))


if __name__ == "__main__":
    main()
