"""A live web view of ``anklegait run`` (``--view``): the ankle against its reference, phase,
speed, torque, current, winding temperature and faults, pushed over a websocket.

``feed`` is the loop's side (a shared-memory ring, written in microseconds); ``server`` the
web side (starlette + uvicorn in its own process, the ``view`` extra); ``view.LiveView`` ties
them together; ``page.html`` is the page (no external scripts).
"""

from anklegait.integrations.liveview.view import LiveView

__all__ = ["LiveView"]
