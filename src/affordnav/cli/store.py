"""``affordnav store``: keep explained timesteps in an Oxigraph store, query and serve it."""

from __future__ import annotations

import argparse
import sys

from affordnav.cli import COMMANDS
from affordnav.errors import UsageError


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "store",
        help=COMMANDS["store"],
        description="A store of explained timesteps (docs/store.md): one named graph per "
        "explained file plus the TBox, queried with the default graph as the union of all.",
    )
    p.set_defaults(func=lambda args: p.error("give a subcommand: add, query or serve"))
    commands = p.add_subparsers(dest="store_command", metavar="SUBCOMMAND")

    add = commands.add_parser(
        "add", help="write explained .owl files into the store (created if missing)",
        description="Write each FILE (written by affordnav explain --format owl, --joint, "
        "--uncertain or --series) into STORE: its scene in the timestep's named graph, its "
        "explanation in a graph of its own (docs/store.md), replacing an earlier version of "
        "the same timestep. All files or none are written.",
    )
    add.add_argument("store", metavar="STORE", help="store directory (created if missing)")
    add.add_argument("files", metavar="FILE", nargs="+", help="explained .owl files")
    add.set_defaults(func=run_add)

    query = commands.add_parser(
        "query", help="run a bundled or own read-only query on the store",
        description="Run QUERY (a bundled name, see affordnav query --list, or a .rq file) "
        "on STORE, the default graph being the union of all timesteps and the TBox.",
    )
    query.add_argument("store", metavar="STORE")
    query.add_argument("query", metavar="QUERY")
    query.add_argument("--format", choices=("table", "csv", "json"), default="table")
    query.add_argument("--bind", action="append", default=[], metavar="NAME=VALUE",
                       help="bind ?NAME to the string VALUE (repeatable)")
    query.add_argument("--bind-iri", action="append", default=[], metavar="NAME=IRI",
                       help="bind ?NAME to the IRI (repeatable)")
    from affordnav.cli.query import add_limit_arguments

    add_limit_arguments(query)  # --timeout, --max-rows, --max-chars, as affordnav query
    query.set_defaults(func=run_query)

    serve = commands.add_parser(
        "serve", help="serve the store over the SPARQL 1.1 Protocol (oxigraph server)",
        description="Serve STORE with the oxigraph server: read-only, on 127.0.0.1, union "
        "default graph, a query timeout. Ctrl-C stops it.",
    )
    serve.add_argument("store", metavar="STORE")
    serve.add_argument("--host", default="127.0.0.1",
                       help="address to listen on (127.0.0.1; anything else exposes the store "
                       "to the network)")
    serve.add_argument("--port", type=int, default=7878, help="port (7878)")
    serve.add_argument("--writable", action="store_true",
                       help="accept SPARQL UPDATE and graph store writes (read-only by default)")
    serve.add_argument("--timeout", type=int, default=30, metavar="S",
                       help="per-query timeout in seconds (30)")
    serve.set_defaults(func=run_serve)


def run_add(args: argparse.Namespace) -> int:
    from affordnav.cli import knowledge
    from affordnav.outputs.store import add

    added = add(args.store, args.files, kb=knowledge(args))
    for item in added:
        print(f"{item.path} -> {args.store}: t={item.timestep}, <{item.graph}> "
              f"({item.triples} triples), <{item.scene_graph}> ({item.scene_triples})")
    return 0


def run_query(args: argparse.Namespace) -> int:
    from affordnav.cli.query import FORMATS, parse_bindings, query_limits
    from affordnav.outputs.query import MissingBindings
    from affordnav.outputs.store import query

    try:
        result = query(args.store, args.query, parse_bindings(args.bind, args.bind_iri),
                       limits=query_limits(args))
    except MissingBindings as exc:
        raise exc.on_command_line() from None
    print(FORMATS[args.format](result), end="")
    return 0


def run_serve(args: argparse.Namespace) -> int:
    from affordnav.outputs.store import is_loopback, serve

    if not args.host:
        raise UsageError("--host", "give an address to listen on")
    mode = "read-write" if args.writable else "read-only"

    def ready(url: str) -> None:
        print(f"serving {args.store} {mode} at {url} (SPARQL 1.1 Protocol; Ctrl-C stops)",
              flush=True)
        if not is_loopback(args.host):
            print(f"affordnav: warning: listening on {args.host}: anyone who can reach this "
                  "machine can query the store", file=sys.stderr, flush=True)

    return serve(args.store, host=args.host, port=args.port, writable=args.writable,
                 timeout_s=args.timeout, ready=ready)
