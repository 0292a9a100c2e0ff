"""The viewer's refusals: one exception class per kind of action the session turns down.

Every refused action of :class:`viewer.session.Session` raises a
:class:`SessionError` (a ``ValueError``) whose message is written for the
person at the browser: it names the value, why it was refused and what to do
instead. The server shows the message as a notification; the session's state is
left exactly as it was before the call.
"""

from __future__ import annotations


class SessionError(ValueError):
    """Base of every action the viewer's session refuses."""


class EditRefused(SessionError):
    """A map edit or marker move was refused (start or goal on an obstacle, off the map...)."""


class OptionRefused(SessionError):
    """An algorithm or option value was refused (unknown name, out of range, D ≤ r...)."""


class MapRejected(SessionError):
    """A map could not be loaded, uploaded or generated (unreadable, too large, no free cell)."""


class HistoryEmpty(SessionError):
    """Undo or redo was asked for with nothing to undo or redo."""


class InvalidAction(SessionError):
    """Any other malformed request: an unknown edit mode, a brush size or speed out of range."""
