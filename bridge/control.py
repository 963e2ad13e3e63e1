"""Experiment control over Zenoh queryables: JSON request in the query payload, JSON reply (a few also as puts).

Every queryable lives under ``<ns>/control/...`` (keys in bridge/keys.py, formats in bridge/README.md). A request is
a JSON object (an empty payload means ``{}``); a successful reply is a JSON object with ``"ok": true`` sent with
``Query.reply``; a failure is ``{"ok": false, "error": "..."}`` sent with ``Query.reply_err``. Handlers run on Zenoh's
threads; they must take the node's lock before touching the body or the controller.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Callable

from bridge.validation import Rejections
from lookreach import jsondoc

Handler = Callable[[dict], dict]

log = logging.getLogger("lookreach.bridge.control")


class ControlError(Exception):
    """A control request that failed: the reply's ``error`` text (raised by handlers and by :func:`request`)."""


def parse_request(payload: bytes | None) -> dict:
    if not payload:
        return {}
    try:
        req = jsondoc.parse(payload.decode("utf-8"))
    except ValueError as err:  # not UTF-8, not JSON, or nested too deeply
        raise ControlError(f"request is not JSON: {err}") from None
    if not isinstance(req, dict):
        raise ControlError("request must be a JSON object")
    return req


def taking(fields: tuple[str, ...], handler: Handler) -> Handler:
    """``handler``, refusing a request with a top-level field it does not take: a misspelt field would otherwise be
    ignored and the request half done (``{"nmae": ...}``)."""
    allowed = frozenset(fields)

    def checked(req: dict) -> dict:
        unknown = sorted(set(req) - allowed)
        if unknown:
            takes = ", ".join(repr(f) for f in fields) if fields else "no fields"
            raise ControlError(f"unknown field {jsondoc.shorten(unknown[0])} (this request takes {takes})")
        return handler(req)

    return checked


def serve(session, key: str, handler: Handler, rejections: Rejections, source: str):
    """Declare a queryable on ``key`` that answers with ``handler(request)``; bad requests are counted and refused."""

    def on_query(query) -> None:
        try:
            payload = query.payload.to_bytes() if query.payload is not None else None
            result = handler(parse_request(payload))
            reply = {"ok": True, **result}
            query.reply(key, json.dumps(reply), encoding="application/json")
        except ControlError as err:
            rejections.add(source, "bad_request", str(err))
            _reply_err(query, str(err))
        except Exception as err:  # a failing hook must not take the node down; the caller sees the error
            log.exception("control %s failed", key)
            rejections.add(source, "control_error", repr(err))
            _reply_err(query, f"{type(err).__name__}: {err}")

    return session.declare_queryable(key, on_query)


def listen(session, key: str, handler: Handler, rejections: Rejections, source: str):
    """The requests of :func:`serve`, sent as puts on the same ``key``: no reply, so the sender does not wait a round
    trip (``control/body/run``, which experiments.rig.BusRig sends every other period). Bad requests are counted as
    the queryable counts them; the handler runs on Zenoh's receiving thread."""
    import zenoh

    def on_sample(sample) -> None:
        if sample.kind != zenoh.SampleKind.PUT:
            return
        try:
            handler(parse_request(sample.payload.to_bytes()))
        except ControlError as err:
            rejections.add(source, "bad_request", str(err))
        except Exception as err:  # as in serve: a failing hook costs the request, not the node
            log.exception("control %s failed", key)
            rejections.add(source, "control_error", repr(err))

    return session.declare_subscriber(key, zenoh.handlers.Callback(on_sample, indirect=False))


def put_publisher(session, key: str):
    """A publisher for the requests :func:`listen` takes: express, and blocking instead of dropping under congestion
    (a request has no reply, so a dropped one would be missed silently)."""
    import zenoh

    return session.declare_publisher(key, express=True, congestion_control=zenoh.CongestionControl.BLOCK)


def _reply_err(query, message: str) -> None:
    try:
        query.reply_err(json.dumps({"ok": False, "error": message}), encoding="application/json")
    except Exception:  # the querier may be gone already
        log.debug("could not send error reply", exc_info=True)


def request(session, key: str, payload: dict | None = None, timeout: float = 5.0) -> dict:
    """Send one control request and return the reply object; raise ControlError on an error reply or no reply."""
    data = json.dumps(payload or {})
    replies = session.get(key, payload=data, timeout=timeout)
    for reply in replies:
        if reply.ok is not None:
            return json.loads(reply.ok.payload.to_bytes())
        err = reply.err
        try:
            doc = json.loads(err.payload.to_bytes())
            message = doc.get("error", str(doc)) if isinstance(doc, dict) else str(doc)
        except ValueError:
            message = err.payload.to_string()
        raise ControlError(message)
    raise ControlError(f"no reply from {key} within {timeout} s (is the node running?)")
