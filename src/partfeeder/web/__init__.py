"""A local web app: design every feeder in the browser.

``partfeeder serve`` runs :func:`partfeeder.web.app.create_app` on uvicorn:
a single page (``static/``, plain JavaScript, no build step) over a JSON API;
every computation runs in a worker process (:mod:`partfeeder.web.jobs`) with
the project's loaders, devices and validation (:mod:`partfeeder.web.work`).
docs/web.md describes the architecture.
"""

from __future__ import annotations

__all__ = ["create_app"]


def create_app(**kwargs):  # type: ignore[no-untyped-def]
    """The ASGI app; see :func:`partfeeder.web.app.create_app`."""
    from partfeeder.web.app import create_app as make

    return make(**kwargs)
