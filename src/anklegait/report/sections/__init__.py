"""Report sections, one module per area: tables, figures and text for ``anklegait demo``.

Computation lives in the domain packages (``data``, ``models``, ``runtime``, ``control``,
``sim``, ``hardware``, ``spring``); a module here calls them and turns their results into
:class:`anklegait.report.Section` content. Domain packages never import this package.
"""
