"""LazyTabs: a Tab whose pages are built when first shown (or first asked for).

The page is ready sooner this way: the browser only receives and draws the
widgets of the tab it shows. On the hand the four tabs were 954 widget models
(2.6 MB of state in one message) of which the Pose tab is less than half;
every widget the kernel holds is sent when the page opens, shown or not, so
a hidden tab that was built costs as much as a shown one.

::

    lazy = LazyTabs(tabs, [build_pose, build_keyframes, build_ik, build_race])
    lazy.page(2)          # the IK tab: built now if it was not, and put in place

Until a page is built its place holds a short "building" note. Building one
tab may ask for another (the Race tab races to the IK tab's targets: its
builder calls ``lazy.page(2)``).
"""
from __future__ import annotations

import ipywidgets as widgets

PLACEHOLDER = "Building this tab…"


class LazyTabs:
    """The pages of ``tabs``, each built by its builder when first needed.

    Parameters
    ----------
    tabs : ipywidgets.Tab
        Its children are replaced: a placeholder per page, then each built page
        in its place.
    builders : sequence of callables
        ``builders[i]()`` returns page ``i`` (a widget). Called at most once.
    on_built : callable, optional
        ``on_built(i, page)`` after page ``i`` was built and put in place.

    Attributes
    ----------
    built : dict
        ``{index: page}`` of the pages built so far.
    """

    def __init__(self, tabs, builders, on_built=None):
        self.tabs, self.builders, self.on_built = tabs, list(builders), on_built
        self.built = {}
        self.placeholders = [widgets.HTML(PLACEHOLDER) for _ in self.builders]
        tabs.children = tuple(self.placeholders)
        tabs.observe(self._shown, names="selected_index")

    def page(self, i: int):
        """Page ``i``, built (and put in the Tab in its placeholder's place) if it was not."""
        if i not in self.built:
            page = self.builders[i]()
            if i in self.built:                 # its builder built it (asked for itself)
                return self.built[i]
            self.built[i] = page
            children = list(self.tabs.children)
            children[i] = page
            self.tabs.children = tuple(children)
            if self.on_built is not None:
                self.on_built(i, page)
        return self.built[i]

    def _shown(self, change):
        if change["new"] is not None and 0 <= change["new"] < len(self.builders):
            self.page(change["new"])

    def stop(self):
        """Build no more pages (the Tab is about to get another rig's)."""
        try:
            self.tabs.unobserve(self._shown, names="selected_index")
        except ValueError:                      # stopped already
            pass

    def close(self):
        """Stop building and close the pages built and the placeholders."""
        self.stop()
        for widget in list(self.built.values()) + self.placeholders:
            _close(widget)


def _close(widget):
    """Close a widget and the boxes inside it, so the browser drops their views
    (and the pictures their WebGL contexts)."""
    for child in getattr(widget, "children", ()):
        if isinstance(child, widgets.Widget):
            _close(child)
    widget.close()
