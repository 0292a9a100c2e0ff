"""The one owner of the viewer's worker threads: long work runs here, off the session's lock.

Work is submitted to a named *lane* (``"plan"``, ``"trace"``); each lane has one
worker thread, so its jobs run in order. Submitting to a lane cancels that
lane's older jobs: a queued one never starts, and a running one sees its
:class:`Token` turn true (a search polls it as ``should_stop``) and gives up.
So a burst of edits plans only what is still wanted, and no request holds the
others up for longer than one uncancellable piece of work.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable
from concurrent.futures import Future
from typing import Any, TypeVar

from planner.cancel import CancelFlag, PlanCancelled

log = logging.getLogger(__name__)

T = TypeVar("T")


Cancelled = PlanCancelled
"""The job was cancelled by a newer one in its lane (or by closing the runner). It is the
planner's own exception: a plan stopped by its token's ``flag`` raises it already."""


class Token:
    """A cancellation flag; calling it answers "should I stop?" (a planner's ``should_stop``).

    ``flag`` is the same request as a :class:`planner.cancel.CancelFlag`, for
    ``planner.plan(..., cancel=token.flag)``: compiled work reads it too.
    """

    def __init__(self) -> None:
        self._event = threading.Event()
        self.flag = CancelFlag()

    def cancel(self) -> None:
        """Ask the job holding this token to stop."""
        self.flag.set()
        self._event.set()

    @property
    def cancelled(self) -> bool:
        """Whether :meth:`cancel` was called."""
        return self._event.is_set()

    def __call__(self) -> bool:
        return self._event.is_set()

    def wait(self, seconds: float) -> bool:
        """Sleep up to ``seconds``; True (at once) if the token is cancelled meanwhile."""
        return self._event.wait(seconds)

    def check(self) -> None:
        """Raise :class:`Cancelled` if the token was cancelled."""
        if self._event.is_set():
            raise Cancelled


class _Lane:
    """One worker thread that runs the newest job it was given; older ones are cancelled."""

    def __init__(self, name: str) -> None:
        self.name = name
        self._cond = threading.Condition()
        self._job: tuple[Callable[[Token], Any], Token, Future[Any]] | None = None
        self._running: Token | None = None
        self._closed = False
        self.thread: threading.Thread | None = None

    def submit(self, work: Callable[[Token], T], token: Token) -> Future[T]:
        future: Future[T] = Future()
        with self._cond:
            self.cancel_all()
            if self._closed:
                future.set_exception(Cancelled())
                return future
            self._job = (work, token, future)
            if self.thread is None:
                self.thread = threading.Thread(
                    target=self._run, name=f"iastar-{self.name}", daemon=True
                )
                self.thread.start()
            self._cond.notify_all()
        return future

    def cancel_all(self) -> None:
        with self._cond:
            if self._running is not None:
                self._running.cancel()
            if self._job is not None:
                _, token, future = self._job
                token.cancel()
                future.set_exception(Cancelled())
                self._job = None

    def _run(self) -> None:
        while True:
            with self._cond:
                while self._job is None and not self._closed:
                    self._cond.wait()
                if self._closed:
                    return
                assert self._job is not None
                work, token, future = self._job
                self._job, self._running = None, token
            try:
                token.check()
                future.set_result(work(token))
            except BaseException as error:  # delivered to whoever waits on the future
                if not isinstance(error, Cancelled):
                    log.warning("a viewer job on %s failed: %r", self.name, error)
                future.set_exception(error)
            finally:
                with self._cond:
                    self._running = None
                    self._cond.notify_all()

    def wait_idle(self, timeout: float | None) -> bool:
        with self._cond:
            return self._cond.wait_for(lambda: self._job is None and self._running is None, timeout)

    def close(self, timeout: float) -> None:
        with self._cond:
            self.cancel_all()
            self._closed = True
            self._cond.notify_all()
            thread = self.thread
        if thread is not None and thread is not threading.current_thread():
            thread.join(timeout)


class Runner:
    """Worker threads by lane; a newer job cancels the older ones of its lane.

    Examples
    --------
    >>> runner = Runner()
    >>> runner.submit("plan", lambda token: 6 * 7).result()
    42
    >>> runner.close()
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._lanes: dict[str, _Lane] = {}
        self._tokens: dict[str, Token] = {}
        self._closed = False

    def token(self, lane: str) -> Token:
        """A token for work the caller runs itself on ``lane``; it cancels the lane's older work.

        The session plans in the thread that asked (outside its lock) with such a
        token, so an edit's caller sees its own refusal while a newer edit still
        cancels it.
        """
        token = Token()
        with self._lock:
            older = self._tokens.get(lane)
            if older is not None:
                older.cancel()
            self._tokens[lane] = token
            if self._closed:
                token.cancel()
        return token

    def submit(self, lane: str, work: Callable[[Token], T]) -> Future[T]:
        """Run ``work(token)`` on ``lane``'s thread, cancelling that lane's older jobs.

        The future raises :class:`Cancelled` if a newer job (or :meth:`close`)
        cancelled this one before or while it ran.
        """
        token = self.token(lane)
        with self._lock:
            worker = self._lanes.get(lane)
            if worker is None:
                worker = self._lanes[lane] = _Lane(lane)
        return worker.submit(work, token)

    def threads(self) -> list[threading.Thread]:
        """The worker threads started so far."""
        with self._lock:
            return [lane.thread for lane in self._lanes.values() if lane.thread is not None]

    def wait_idle(self, timeout: float | None = None) -> bool:
        """Wait until no lane has work; True if that happened within ``timeout`` seconds."""
        with self._lock:
            lanes = list(self._lanes.values())
        return all(lane.wait_idle(timeout) for lane in lanes)

    def close(self, timeout: float = 5.0) -> None:
        """Cancel all work and stop the threads (idempotent); later submissions are cancelled."""
        with self._lock:
            self._closed = True
            for token in self._tokens.values():
                token.cancel()
            lanes = list(self._lanes.values())
        for lane in lanes:
            lane.close(timeout)
