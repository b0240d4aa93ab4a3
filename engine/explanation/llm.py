"""The part every LLM explainer shares: bounded retries, time budget, fallback, checks.

Backends only send one request and say how it failed; the policy of DESIGN §8 (at most 2
retries with backoff, Retry-After honoured up to 10 s, 60 s per explanation, the offline text
with a plain message instead of a crash) lives here once, so both backends behave alike.
"""

from __future__ import annotations

import contextlib
import importlib
import logging
import re
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from email.utils import parsedate_to_datetime
from typing import Any

from engine.errors import Cancelled
from engine.explanation.base import ShouldStop, raise_if_stopped
from engine.explanation.checks import check_explanation
from engine.explanation.context import ExplanationContext, build_prompt
from engine.explanation.http_bounds import (
    MAX_REPLY_BYTES,
    DeadlinePassed,
    RedirectRefused,
    ReplyCutShort,
    ReplyTooLarge,
    UnreadableEncoding,
    bound_reason,
)
from engine.explanation.offline import offline_explanation
from engine.explanation.reply import MalformedReply, parse_reply
from engine.explanation.settings import ExplainerSettings
from engine.explanation.structured import ServiceReply
from engine.explanation.types import Backend, Check, Explanation
from engine.redaction import redact_text

logger = logging.getLogger(__name__)

REQUEST_GRACE_SECONDS = 0.5
"""How long past its timeout a request is waited for before it is given up (issue 12)."""

CANCEL_POLL_SECONDS = 0.05
"""How often a waiting request looks for a cancel."""

_MIN_REQUEST_SECONDS = 0.2
"""Below this much budget left, another request cannot succeed: fall back instead."""

SDK_MODULES = {"gemini": "google.genai", "openai": "openai"}
"""The SDK each backend imports, loaded before a request's clock starts."""

SERVICE_NAMES = {"gemini": "Gemini", "openai": "the language model server"}


class ServiceFailure(Exception):
    """One request failed. `message` is plain, shown to users, and never holds the key."""

    def __init__(self, message: str, *, retryable: bool, retry_after: float | None = None):
        """Record why (message), whether trying again may help, and the server's wait hint."""
        super().__init__(message)
        self.message = message
        self.retryable = retryable
        self.retry_after = retry_after


Request = Callable[[str, float, tuple[str, ...]], "str | ServiceReply | None"]
"""Send (prompt, timeout in seconds, feature names); return the reply text (or a
`ServiceReply`: the text and what the explanation records about the request) or raise
ServiceFailure. The names let a backend build its response schema."""


def retry_after_seconds(headers: Mapping[str, str] | None) -> float | None:
    """The Retry-After header in seconds (a number or an HTTP date), or None."""
    if not headers:
        return None
    value = headers.get("retry-after") or headers.get("Retry-After")
    if value is None:
        return None
    try:
        return max(0.0, float(value))
    except ValueError:
        pass
    try:
        moment = parsedate_to_datetime(value)
    except (TypeError, ValueError):
        return None
    return max(0.0, moment.timestamp() - time.time())


def seconds_text(seconds: float) -> str:
    """A time limit as people say it: "20 seconds", "1.5 seconds", "17 seconds" (never
    "16.6948": what is left of a budget is rarely a round number)."""
    shown = f"{seconds:.0f}" if seconds >= 10 else f"{seconds:.2g}"
    return f"{shown} second" + ("" if shown == "1" else "s")


def reason_name(value: object) -> str:
    """A service's reason code (an SDK enum or its text) as a short, safe name: 'SAFETY'."""
    name = getattr(value, "name", None) or str(value)
    return re.sub(r"[^A-Za-z0-9_]", "", name)[:40] or "unknown"


def _capitalised(service: str) -> str:
    """The service's name at the start of a sentence ("the language model server" -> "The ...")."""
    return service[:1].upper() + service[1:]


def failure_for_status(
    service: str, status: int, headers: Mapping[str, str] | None, key_variable: str
) -> ServiceFailure:
    """A plain-words failure for an HTTP error status (why: users can act on these words)."""
    after = retry_after_seconds(headers)
    name = _capitalised(service)
    if status in (401, 403):
        return ServiceFailure(
            f"{name} refused the key (HTTP {status}). Check {key_variable}.",
            retryable=False,
        )
    if status == 429:
        return ServiceFailure(
            f"{name} is busy or the usage quota is used up (HTTP 429).",
            retryable=True,
            retry_after=after,
        )
    if status == 408 or status >= 500:
        return ServiceFailure(
            f"{name} had a problem on its side (HTTP {status}).",
            retryable=True,
            retry_after=after,
        )
    if status == 404:
        return ServiceFailure(
            f"{name} does not know this model or address (HTTP 404). Check the model name "
            "and the base URL.",
            retryable=False,
        )
    return ServiceFailure(
        f"{name} rejected the request (HTTP {status}). The key, the model name or the "
        "address may be wrong.",
        retryable=False,
    )


def failure_for_exception(service: str, error: BaseException, timeout: float) -> ServiceFailure:
    """A plain-words failure for a transport error, told apart by class name.

    By name, because the SDKs raise httpx or httpx2 classes (or wrap them); the exception's
    text is never used, so no URL, header or key can leak into a message.
    """
    name = _capitalised(service)
    bound = bound_reason(error)
    if isinstance(bound, ReplyTooLarge):
        return ServiceFailure(
            f"{name} sent a reply larger than {MAX_REPLY_BYTES // 1024} KB; it was not read.",
            retryable=False,
        )
    if isinstance(bound, UnreadableEncoding):
        return ServiceFailure(
            f"{name} sent its reply in an encoding that was not asked for; it was not read.",
            retryable=False,
        )
    if isinstance(bound, DeadlinePassed):
        return ServiceFailure(
            f"{name} did not finish its reply within {seconds_text(timeout)}.", retryable=True
        )
    if isinstance(bound, RedirectRefused):
        return ServiceFailure(
            f"{name} answered with a redirect (HTTP {bound.status}) to another address, "
            f"{bound.origin}. Redirects to another address are never followed, so neither the "
            "prompt nor the key was sent there; if that address is the right one, set the "
            "base URL to it.",
            retryable=False,
        )
    if isinstance(bound, ReplyCutShort):
        how = "closed the connection" if bound.closed else "stopped sending"
        return ServiceFailure(
            f"{name} {how} partway through its reply: it announced {bound.announced:,} bytes "
            f"and sent {bound.received:,}. The reply was not used.",
            retryable=True,
        )
    names = {cls.__name__ for cls in type(error).__mro__}
    if "TooManyRedirects" in names:
        return ServiceFailure(
            f"{name} redirected the request in a loop; it was given up.", retryable=False
        )
    if names & {"InvalidURL", "UnsupportedProtocol", "LocalProtocolError"}:
        return ServiceFailure(
            f"The address of {service} is not a valid URL: check its base URL setting.",
            retryable=False,
        )
    if names & {"TimeoutException", "APITimeoutError", "ReadTimeout", "TimeoutError"}:
        return ServiceFailure(
            f"{name} did not answer within {seconds_text(timeout)}.", retryable=True
        )
    if names & {"TransportError", "APIConnectionError", "ConnectionError", "OSError"}:
        return ServiceFailure(
            f"Could not reach {service}: the network or the server is down, or the connection "
            "was dropped.",
            retryable=True,
        )
    return ServiceFailure(
        f"{name} failed in an unexpected way ({type(error).__name__}).",
        retryable=False,
    )


def fallback_explanation(
    context: ExplanationContext, backend: Backend, check: Check
) -> Explanation:
    """The offline explanation, marked as replacing `backend`'s, with `check` saying why."""
    offline = offline_explanation(context)
    return offline.model_copy(update={"fallback_from": backend, "checks": (check, *offline.checks)})


@dataclass
class LLMExplainer:
    """An explainer that asks a language model through `request`, within DESIGN §8's bounds.

    `sleep` and `clock` are injectable so tests of the waiting policy need not wait.
    """

    backend: Backend
    model: str
    settings: ExplainerSettings
    request: Request
    sleep: Callable[[float], None] = field(default=time.sleep, repr=False)
    clock: Callable[[], float] = field(default=time.monotonic, repr=False)

    def _ask(
        self,
        prompt: str,
        timeout: float,
        names: tuple[str, ...],
        should_stop: ShouldStop | None = None,
    ) -> str | None:
        """One request, within `timeout` seconds of wall clock and cancellable.

        Anything but a classified failure or a cancel becomes a failure too. Why: a client
        that cannot even be built (a malformed base URL, a bad option) raises before the
        backend's own `try`, and an explainer must never raise for that (§8). The request
        runs in a daemon thread that this one waits for (issue 12): the SDKs' timeouts bound
        each read, not the request, and a cancel or a quit must not wait for a socket. The
        transport ends an abandoned request at the same deadline (`http_bounds`).
        """
        module = SDK_MODULES.get(self.backend)
        if module is not None:  # the import (seconds, cold) is not the service's time
            with contextlib.suppress(ImportError):
                importlib.import_module(module)
        outcome: dict[str, Any] = {}
        done = threading.Event()

        def send() -> None:
            try:
                outcome["text"] = self.request(prompt, timeout, names)
            except BaseException as error:  # handed to the waiting thread
                outcome["error"] = error
            finally:
                done.set()

        worker = threading.Thread(target=send, name="wumpus-llm-request", daemon=True)
        worker.start()
        end = time.monotonic() + timeout + REQUEST_GRACE_SECONDS
        service = SERVICE_NAMES.get(self.backend, self.backend)
        while not done.wait(CANCEL_POLL_SECONDS):
            raise_if_stopped(should_stop)
            if time.monotonic() > end:
                raise ServiceFailure(
                    f"{_capitalised(service)} did not finish its reply within "
                    f"{seconds_text(timeout)}.",
                    retryable=True,
                )
        error = outcome.get("error")
        if error is None:
            return outcome.get("text")
        if isinstance(error, (ServiceFailure, Cancelled)):
            raise error
        if not isinstance(error, Exception):
            raise error
        raise failure_for_exception(service, error, timeout) from None

    def _wait(self, seconds: float, should_stop: ShouldStop | None) -> None:
        """Sleep in short steps, so a cancel is noticed within a tenth of a second."""
        end = self.clock() + seconds
        while (left := end - self.clock()) > 0:
            raise_if_stopped(should_stop)
            self.sleep(min(left, 0.1))
        raise_if_stopped(should_stop)

    def _secrets(self) -> tuple[str, ...]:
        """The keys this explainer sends (the environment's secrets are redacted too)."""
        keys = (self.settings.gemini_api_key, self.settings.openai_api_key)
        return tuple(key.reveal() for key in keys if key is not None)

    def _received(self, explanation: Explanation, record: Mapping[str, Any]) -> Explanation:
        """The service's explanation with what the backend recorded, validated (every string
        `SafeText`) and with every key taken out of every string.

        The one place a reply's text is redacted, before anything shows, logs, checks, saves
        or exports it (a server that echoes the `Authorization` header into its reply showed
        the key on the results screen). `model_validate`, not `model_copy(update=...)`: the
        recorded model name is the server's text, and only validation makes it safe.
        """
        secrets = self._secrets()

        def clean(value: Any) -> Any:
            if isinstance(value, str):
                return redact_text(value, secrets)
            if isinstance(value, dict):
                return {clean(key): clean(item) for key, item in value.items()}
            if isinstance(value, (list, tuple)):
                return [clean(item) for item in value]
            return value

        return Explanation.model_validate(clean({**explanation.model_dump(), **record}))

    def _fail(self, context: ExplanationContext, kind: str, message: str) -> Explanation:
        """Log a plain message (keys redacted) and return the offline fallback."""
        message = redact_text(message, self._secrets())
        logger.warning("explainer %s/%s: %s", self.backend, self.model, message)
        note = " The built-in explanation is shown instead."
        check = Check(kind=kind, message=message + note)  # type: ignore[arg-type]
        return fallback_explanation(context, self.backend, check)

    def explain(
        self, context: ExplanationContext, *, should_stop: ShouldStop | None = None
    ) -> Explanation:
        """Ask the model; on failure retry within bounds, then fall back (never raise)."""
        raise_if_stopped(should_stop)
        prompt = build_prompt(context)
        names = tuple(item.name for item in context.summary)
        settings = self.settings
        start = self.clock()
        attempt = 0
        while True:
            remaining = settings.total_budget - (self.clock() - start)
            timeout = min(settings.timeout, remaining)
            try:
                text = self._ask(prompt, timeout, names, should_stop)
            except ServiceFailure as failure:
                wait = settings.backoff * 2**attempt
                if failure.retry_after is not None:
                    wait = min(failure.retry_after, settings.retry_after_cap)
                spent = self.clock() - start
                if not failure.retryable or attempt >= settings.max_retries:
                    return self._fail(context, "error", failure.message)
                if spent + wait + _MIN_REQUEST_SECONDS > settings.total_budget:
                    return self._fail(
                        context,
                        "error",
                        f"{failure.message} There was no time left to try again "
                        f"(at most {settings.total_budget:g} seconds per explanation).",
                    )
                logger.info("explainer %s: retrying after %.1f s", self.backend, wait)
                self._wait(wait, should_stop)
                attempt += 1
                continue
            raise_if_stopped(should_stop)
            record: dict = {}
            stop_reason = None
            if isinstance(text, ServiceReply):  # issue 14: how it was asked, who answered
                text, record, stop_reason = text.text, text.record, text.stop_reason
            try:
                explanation = parse_reply(
                    text,
                    backend=self.backend,
                    model=self.model,
                    feature_names=names,
                )
            except MalformedReply as malformed:
                service = SERVICE_NAMES.get(self.backend, self.backend)
                # Why the service stopped (a refusal, a safety block, the length limit) says
                # more than what is missing from the text ("empty", "not a JSON object").
                return self._fail(
                    context,
                    "malformed",
                    f"The reply from {service} could not be used: {stop_reason or malformed}.",
                )
            explanation = self._received(explanation, record)
            figures = (context.evaluation, *reversed(context.previous))
            checks = check_explanation(explanation, context.summary, figures, context=context)
            return explanation.model_copy(update={"checks": checks})
