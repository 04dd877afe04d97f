"""``monolayer explore``: the linear theory as an interactive browser page.

* :mod:`~monolayer.explore.model`: what the page shows, computed from the library (no
  browser, no Bokeh);
* :mod:`~monolayer.explore.runconfig`: the ``monolayer simulate`` configuration of a point;
* :mod:`~monolayer.explore.app`: the Bokeh layout and server (needs ``monolayer[explore]``).
"""
