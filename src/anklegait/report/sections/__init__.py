"""Report sections, one module per area: tables, figures and text for ``anklegait demo``.

Renderers only: a section function takes results already computed (by the domain packages
``data``, ``models``, ``runtime``, ``control``, ``sim``, ``hardware``, ``spring``, and for the
demo by its stage runners in :mod:`anklegait.demo`) and turns them into
:class:`anklegait.report.Section` content; it never runs a study, a solve, a session, a
simulation or a training. Domain packages never import this package.
"""
