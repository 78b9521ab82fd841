"""``planner serve``: the playground's web server (uvicorn) on this machine."""

from __future__ import annotations

import argparse
import socket
import threading
import time
import webbrowser

from planner import argtypes as t
from planner.errors import PlannerError


def add_serve_parser(sub) -> None:
    p = sub.add_parser("serve", help="the planning playground: a web page with editors, "
                                     "checks, explanations and the solver")
    p.add_argument("--port", type=t.int_range(0, 65535), default=8000,
                   help="TCP port (default 8000; 0 picks a free one)")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to listen on (default 127.0.0.1: this machine only; "
                        "0.0.0.0 lets a classroom in)")
    p.add_argument("--open", action="store_true", help="open the page in a browser")
    p.add_argument("--workers", type=t.int_range(1, 64), default=2,
                   help="solves run at once, each in its own process (default 2); "
                        "the others wait in a queue")
    p.add_argument("--max-time", type=t.float_range(positive=True), default=60.0,
                   help="the longest time limit a page may ask for a solve, seconds (default 60)")
    p.add_argument("--max-queue", type=t.int_range(1), default=100,
                   help="solves that may wait at once (default 100); past it: 'busy'")
    p.add_argument("--memory", type=t.int_range(256), default=3072,
                   help="address space of each worker process, MB (default 3072)")
    p.set_defaults(func=cmd_serve)


def cmd_serve(args: argparse.Namespace) -> int:
    """Serve until Ctrl-C."""
    try:
        import uvicorn

        from planner.serve.app import Settings, create_app
    except ImportError as exc:
        raise PlannerError(f"'planner serve' needs {exc.name}",
                           hint="pip install 'planner[serve]'") from exc
    settings = Settings(solvers=args.workers, max_time=args.max_time, max_queue=args.max_queue,
                        memory_mb=args.memory, default_time=min(10.0, args.max_time))
    config = uvicorn.Config(create_app(settings), host=args.host, port=args.port,
                            log_level="warning")
    server = uvicorn.Server(config)
    sock = _listen(args.host, args.port)

    def announce() -> None:
        # the port is known once uvicorn listens (--port 0 picks one)
        while not server.started:
            if server.should_exit:
                return
            time.sleep(0.05)
        port = server.servers[0].sockets[0].getsockname()[1]
        host = "127.0.0.1" if args.host in ("0.0.0.0", "::", "") else args.host
        url = f"http://{host}:{port}/"
        print(f"planner playground at {url} (Ctrl-C stops it)", flush=True)
        if args.open:
            webbrowser.open(url)

    threading.Thread(target=announce, daemon=True).start()
    server.run(sockets=[sock])
    return 0


def _listen(host: str, port: int) -> socket.socket:
    """The server's socket, bound before any worker starts, so that a port in
    use is bad input (exit 2) with what to do, not a log line later."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except OSError as exc:
        sock.close()
        raise PlannerError(f"cannot listen on {host}:{port}: {exc.strerror or exc}",
                           hint="choose another --port (0 picks a free one), or --host") from exc
    sock.listen(128)
    return sock
