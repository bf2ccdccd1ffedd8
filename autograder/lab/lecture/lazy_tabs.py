"""LazyTabs: a Tab whose pages are built when first shown (or first asked for).

The page is ready sooner this way: the browser only receives and draws the
widgets of the tab it shows. On the hand the four tabs were 954 widget models
(2.6 MB of state in one message) of which the Pose tab is less than half;
every widget the kernel holds is sent when the page opens, shown or not, so
a hidden tab that was built costs as much as a shown one.

::

    lazy = LazyTabs(tabs, [build_pose, build_keyframes, build_ik, build_race])
    lazy.page(2)          # the IK tab: built now if it was not, and put in its box

Each of the Tab's children is a box (``holders``) that gets its page when the
page is built, a short "building" note until then: the Tab's children never
change, so the browser keeps the views of the other tabs (replacing a child
of an ipywidgets Tab re-creates the views from there on, and Lumino's tab bar
then chose another tab, which built another page, which replaced another
child...).
"""
from __future__ import annotations

import ipywidgets as widgets

PLACEHOLDER = "Building this tab…"


class LazyTabs:
    """The pages of ``tabs``, each built by its builder when first needed.

    Parameters
    ----------
    tabs : ipywidgets.Tab
        Its children become ``holders``: a box per page, which gets the page when
        it is built.
    builders : sequence of callables
        ``builders[i]()`` returns page ``i`` (a widget). Called at most once.
    on_built : callable, optional
        ``on_built(i, page)`` after page ``i`` was built (before it is shown).
    now : iterable of int
        The pages to build at once, before the Tab gets its boxes (no note
        flashes by where a page is shown).

    Attributes
    ----------
    built : dict
        ``{index: page}`` of the pages built so far.
    holders : list of ipywidgets.VBox
        The Tab's children: page ``i`` (or the note) is ``holders[i].children[0]``.
    """

    def __init__(self, tabs, builders, on_built=None, now=()):
        self.tabs, self.builders, self.on_built = tabs, list(builders), on_built
        self.built = {}
        self._stopped = False
        for i in now:
            self._build(i)
        self.holders = [widgets.VBox([self.built[i] if i in self.built else widgets.HTML(PLACEHOLDER)])
                        for i in range(len(self.builders))]
        tabs.children = tuple(self.holders)
        tabs.observe(self._shown, names="selected_index")

    def page(self, i: int):
        """Page ``i``, built (and put in its box, in place of the note) if it was not
        (None if it was not and ``stop`` was called)."""
        if i not in self.built and not self._stopped:
            self._build(i)
            note = self.holders[i].children
            self.holders[i].children = (self.built[i],)
            for widget in note:
                widget.close()
        return self.built.get(i)

    def _build(self, i):
        page = self.builders[i]()
        self.built.setdefault(i, page)          # (its builder may have asked for itself)
        if self.on_built is not None:
            self.on_built(i, page)

    def build_the_rest(self):
        """Build every page not built yet (each put in its box)."""
        for i in range(len(self.builders)):
            if self._stopped:
                return
            self.page(i)

    def _shown(self, change):
        if not self._stopped and change["new"] is not None and 0 <= change["new"] < len(self.builders):
            self.page(change["new"])

    def stop(self):
        """Build no more pages (the Tab is about to get another rig's)."""
        self._stopped = True
        try:
            self.tabs.unobserve(self._shown, names="selected_index")
        except ValueError:                      # stopped already
            pass

    def close(self):
        """Stop building and close the pages built, their boxes and the notes."""
        self.stop()
        for widget in self.holders:
            _close(widget)


def _close(widget):
    """Close a widget and the boxes inside it, so the browser drops their views
    (and the pictures their WebGL contexts)."""
    for child in getattr(widget, "children", ()):
        if isinstance(child, widgets.Widget):
            _close(child)
    widget.close()
