"""``lookreach body``, ``lookreach brain``, ``lookreach run``: the bus processes (zenoh is imported in the handlers)."""

from __future__ import annotations

import argparse
import json
import logging
import re
import signal
import sys

from bridge.keys import DEFAULT_NAMESPACE, check_namespace
from lookreach import jsondoc
from lookreach.argtypes import non_negative_int, positive_float, positive_int, seed

LOG_FORMAT = "%(asctime)s %(name)s %(levelname)s: %(message)s"
LOG_LEVELS = ("DEBUG", "INFO", "WARNING", "ERROR", "CRITICAL")


def register(sub: argparse._SubParsersAction) -> None:
    body = sub.add_parser("body", help="run the robot body (simulation) as a bus node")
    _session_args(body)
    _body_args(body)
    body.set_defaults(func=_run_body)

    brain = sub.add_parser("brain", help="run a brain (controller) as a bus node")
    _session_args(brain)
    _brain_args(brain)
    brain.set_defaults(func=_run_brain)

    run = sub.add_parser("run", help="launch a body and a brain process on this machine and supervise them")
    run.add_argument("--ns", default=DEFAULT_NAMESPACE, type=namespace, help="key namespace (default: %(default)s)")
    run.add_argument("--mode", choices=("lockstep", "realtime"), default="lockstep")
    run.add_argument(
        "--body-endpoint", default=None, type=endpoint, help="where the body listens (default tcp/127.0.0.1:7447)"
    )
    run.add_argument(
        "--brain-endpoint", default=None, type=endpoint, help="where the brain listens (default tcp/127.0.0.1:7448)"
    )
    run.add_argument("--log-level", default="INFO", type=str.upper, choices=LOG_LEVELS)
    _body_args(run, for_run=True)
    _brain_args(run, for_run=True)
    run.set_defaults(func=_run_both)


def namespace(text: str) -> str:
    """An argparse type for ``--ns``: a plain key prefix (bridge.keys.check_namespace)."""
    try:
        return check_namespace(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


_PROTOCOL = re.compile(r"[a-z][a-z0-9-]*")
_PORT = re.compile(r"[0-9]{1,5}")


def endpoint(text: str) -> str:
    """An argparse type for Zenoh endpoints: ``<protocol>/<address>[?<metadata>][#<config>]`` (protocol in lower
    case); for the IP protocols (tcp, udp, tls, quic, ws) the address is ``host:port`` with a port in 0..65535 and
    an IPv6 host in brackets."""
    proto, sep, rest = text.partition("/")
    address = rest.split("?", 1)[0].split("#", 1)[0]
    if not sep or not address or not _PROTOCOL.fullmatch(proto):
        raise argparse.ArgumentTypeError(f"expected <protocol>/<address>, e.g. tcp/127.0.0.1:7447, got {text!r}")
    if proto in ("tcp", "udp", "tls", "quic", "ws"):
        host, colon, port = address.rpartition(":")
        if not colon or not host or not _PORT.fullmatch(port) or int(port) > 65535:
            raise argparse.ArgumentTypeError(f"expected {proto}/<host>:<port> (port 0..65535), got {text!r}")
        if ":" in host and not (host.startswith("[") and host.endswith("]")):
            raise argparse.ArgumentTypeError(f"an IPv6 host goes in brackets, e.g. {proto}/[::1]:7447, got {text!r}")
    return text


def _session_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--ns", default=DEFAULT_NAMESPACE, type=namespace, help="key namespace (default: %(default)s)")
    p.add_argument(
        "--listen", action="append", default=[], type=endpoint, metavar="ENDPOINT", help="e.g. tcp/0.0.0.0:7447"
    )
    p.add_argument(
        "--connect", action="append", default=[], type=endpoint, metavar="ENDPOINT", help="e.g. tcp/robot.local:7447"
    )
    p.add_argument("--mode", choices=("lockstep", "realtime"), default="lockstep")
    p.add_argument(
        "--lease-ms", type=positive_int, default=1000, help="link lease: a silent peer is dropped after this"
    )
    p.add_argument("--log-level", default="INFO", type=str.upper, choices=LOG_LEVELS)


def _body_args(p: argparse.ArgumentParser, for_run: bool = False) -> None:
    p.add_argument("--scene", default="three", help="shipped scene name or path to a scene JSON file")
    p.add_argument(
        "--seed", type=seed, default=0, help="passed to a --body-factory (the built-in body is deterministic)"
    )
    p.add_argument("--steps", type=positive_int, default=None, help="stop after this many control periods")
    p.add_argument("--duration", type=positive_float, default=None, help="stop after this many wall seconds")
    p.add_argument(
        "--body-factory",
        default=None,
        metavar="MODULE:FUNCTION",
        help="build the body with FUNCTION(scene=..., seed=...) instead of body.Body (stand-ins, other robots)",
    )
    if not for_run:
        p.add_argument(
            "--command-timeout", type=positive_float, default=0.2, help="free-running: stop on older commands [s]"
        )
        p.add_argument(
            "--gated",
            action="store_true",
            help="lockstep: advance only as far as control/body/run allows (reproducible experiments)",
        )


def _brain_args(p: argparse.ArgumentParser, for_run: bool = False) -> None:
    p.add_argument("--controller", default="dnf", help="registered controller name or MODULE:FACTORY (default: dnf)")
    p.add_argument(
        "--option", action="append", default=[], metavar="KEY=VALUE", help="controller option (VALUE parsed as JSON)"
    )
    p.add_argument(
        "--telemetry-every", type=non_negative_int, default=1, help="publish telemetry every N steps (0: never)"
    )
    if not for_run:
        p.add_argument("--seed", type=seed, default=0)
        p.add_argument("--steps", type=positive_int, default=None, help="stop after this many controller steps")
        p.add_argument("--duration", type=positive_float, default=None, help="stop after this many wall seconds")


def parse_options(items: list[str]) -> dict:
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            from lookreach.cli import CliError

            raise CliError(f"--option expects KEY=VALUE, got {item!r}")
        try:
            out[key] = jsondoc.parse(value)
        except json.JSONDecodeError:  # not JSON: the text itself (--option maps=/path/to/maps.npz)
            out[key] = value
        except ValueError as err:  # JSON, but nested too deeply or with a key twice
            from lookreach.cli import CliError

            raise CliError(f"--option {key}: {err}") from None
    return out


def _setup_logging(level: str) -> None:
    logging.basicConfig(level=getattr(logging, level.upper()), format=LOG_FORMAT, stream=sys.stderr)


def _session(args, default_listen: tuple[str, ...], default_connect: tuple[str, ...]):
    from bridge.session import SessionConfig

    if args.listen or args.connect:
        listen, connect = tuple(args.listen), tuple(args.connect)
    else:
        listen, connect = default_listen, default_connect
    return SessionConfig(listen=listen, connect=connect, lease_ms=args.lease_ms)


def _run_node(node) -> int:
    """Run a node with SIGINT/SIGTERM turned into a clean stop (a second Ctrl-C interrupts for real)."""

    def on_signal(signum, _frame):
        node.log.info("signal %d: stopping", signum)
        node.stop()
        signal.signal(signal.SIGINT, signal.default_int_handler)

    from bridge.session import SessionError
    from lookreach.cli import CliError

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    try:
        return node.run()
    except SessionError as err:
        raise CliError(f"--listen / --connect: {err}") from None


def make_body(scene: str, seed: int, factory: str | None):
    """The body for ``lookreach body``: body.Body on a loaded scene, or ``factory(scene=, seed=)``."""
    if factory:
        from bridge.controllers import resolve

        body = resolve(factory)(scene=scene, seed=seed)
        # What BodyNode uses (hold() is optional): said now, not as a traceback in its loop.
        lacks = [f"{m}()" for m in ("reset", "step") if not callable(getattr(body, m, None))]
        lacks += [] if hasattr(body, "scene") else ["scene"]
        if lacks:
            raise TypeError(f"{factory} built a {type(body).__name__}, which has no {', '.join(lacks)}")
        return body
    from body import Body, BodyConfig, load_scene

    return Body(BodyConfig(), scene=load_scene(scene))


def _run_body(args) -> int:
    from bridge.body_node import BodyNode
    from bridge.session import DEFAULT_BODY_ENDPOINT
    from lookreach.cli import CliError

    _setup_logging(args.log_level)
    try:
        body = make_body(args.scene, args.seed, args.body_factory)
    except (OSError, ImportError, AttributeError, KeyError, TypeError, ValueError) as err:
        # a bad scene, or a --body-factory that does not resolve or does not take (scene=, seed=)
        raise CliError(f"cannot build the body: {err}") from None
    dt = float(getattr(getattr(body, "config", None), "dt", 0.01))
    try:
        config = _body_config(args, dt)
    except ValueError as err:
        raise CliError(f"bad body options: {err}") from None
    session = _session(args, (DEFAULT_BODY_ENDPOINT,), ())
    return _run_node(BodyNode(body, config, session))


def _body_config(args, dt: float):
    from bridge.body_node import BodyNodeConfig

    return BodyNodeConfig(
        ns=args.ns,
        mode=args.mode,
        dt=dt,
        command_timeout=args.command_timeout,
        steps=args.steps,
        duration=args.duration,
        gated=args.gated,
    )


def _reason(err: Exception) -> object:
    """What went wrong, for a message: a KeyError's text without the quotes its str() adds."""
    return err.args[0] if isinstance(err, KeyError) and err.args else err


def _run_brain(args) -> int:
    from bridge.brain_node import BrainNode, BrainNodeConfig
    from bridge.controllers import make_controller
    from bridge.session import DEFAULT_BODY_ENDPOINT, DEFAULT_BRAIN_ENDPOINT
    from lookreach.cli import CliError

    _setup_logging(args.log_level)
    options = parse_options(args.option)
    options.setdefault("seed", args.seed)
    try:
        controller = make_controller(args.controller, **options)
    except (KeyError, ImportError, AttributeError, TypeError, ValueError) as err:
        raise CliError(f"cannot build controller {args.controller!r}: {_reason(err)}") from None
    config = BrainNodeConfig(
        ns=args.ns, mode=args.mode, telemetry_every=args.telemetry_every, steps=args.steps, duration=args.duration
    )
    session = _session(args, (DEFAULT_BRAIN_ENDPOINT,), (DEFAULT_BODY_ENDPOINT,))
    return _run_node(BrainNode(controller, config, session, name=args.controller))


def _run_both(args) -> int:
    from bridge.controllers import controller_factory, resolve
    from bridge.launcher import LaunchConfig, launch
    from lookreach.cli import CliError

    # What a child would refuse after the launch is said before either process starts: a scene the built-in body
    # cannot load, a --body-factory or --controller that does not import (building them is the children's work).
    if not args.body_factory:
        from body import load_scene

        try:
            load_scene(args.scene)
        except ValueError as err:
            raise CliError(f"--scene: {err}") from None
    else:
        try:
            resolve(args.body_factory)
        except (ImportError, AttributeError, ValueError) as err:
            raise CliError(f"--body-factory: {err}") from None
    try:
        controller_factory(args.controller)
    except (KeyError, ImportError, AttributeError, ValueError) as err:
        raise CliError(f"--controller: {_reason(err)}") from None
    _setup_logging(args.log_level)
    return launch(LaunchConfig.from_args(args))
