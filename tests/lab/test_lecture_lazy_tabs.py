"""The lecture page builds a rig's tabs when first shown (autograder.lab.lecture.lazy_tabs).

Every widget the kernel holds is sent to the browser when the page opens, so
the page opens with only the shown tab's widgets; the others come when their
tab is first shown, or asked for from code (``app.ik``), and then behave as
if they had been there from the start.
"""
import ipywidgets as widgets
import numpy as np
import pytest

from autograder.lab.lecture import lecture_app
from autograder.lab.lecture.ik_tab import HINT, rest_targets
from autograder.lab.lecture.lazy_tabs import PLACEHOLDER


@pytest.fixture
def app(tmp_path, monkeypatch):
    """The page with our bundled rigs only (an empty course-data folder), on the hand."""
    monkeypatch.delenv("KINLIB_COURSE_DATA", raising=False)
    return lecture_app(tmp_path)


def test_the_page_opens_with_only_the_pose_and_race_tabs_built(app):
    assert set(app.rig_tabs.built) == {0, 3}
    pages = [box.children[0] for box in app.tabs.children]
    assert pages[0] is app.rig_tabs.built[0] and pages[3] is app.rig_tabs.built[3]
    assert [page.value for page in pages[1:3]] == [PLACEHOLDER] * 2
    assert app.tabs.titles == ("Pose", "Keyframes", "IK", "Race")


def test_the_opened_page_holds_less_than_half_the_widgets_of_its_four_tabs(tmp_path, monkeypatch):
    monkeypatch.delenv("KINLIB_COURSE_DATA", raising=False)
    before = set(widgets.widget._instances)
    app = lecture_app(tmp_path)
    opened = len(set(widgets.widget._instances) - before)
    for i in (1, 2, 3):
        app.tabs.selected_index = i
    every_tab = len(set(widgets.widget._instances) - before)
    assert opened < 0.5 * every_tab, (opened, every_tab)


def test_showing_a_tab_builds_it_in_its_place_with_the_headers_settings(app):
    app.grid.value = True
    app.show_controls.value = False
    app.tabs.selected_index = 2
    ik = app.rig_tabs.built[2]
    assert app.tabs.children[2].children == (ik,) and app.ik is ik
    assert "kin-view" in ik.view.widget._dom_classes
    assert ik.view.grid.visible and not ik.view.axes.visible
    assert ik.view.renderer.width == app.pose.view.renderer.width     # both for hidden controls
    assert set(app.rig_tabs.built) == {0, 2, 3}


def test_a_race_before_the_ik_tab_was_shown_races_to_its_targets(app):
    app.tabs.selected_index = 3
    assert set(app.rig_tabs.built) == {0, 3}
    app.race.iterations.value = 2
    app.race.race()                               # to targets nobody moved: the rest effectors
    assert set(app.rig_tabs.built) == {0, 3}
    assert "move them in the IK tab" in app.race.table.value
    ik = app.ik
    assert np.allclose(ik.targets.targets, rest_targets(ik.rig))
    ik.targets.set_targets(ik.targets.targets + 10 * ik.view.scale)    # far beyond the fingers
    app.race.race()
    assert "out of reach" in app.race.table.value


def test_building_a_tab_leaves_the_tabs_children_as_they_were(app):
    boxes = app.tabs.children
    app.tabs.selected_index = 1
    app.ik
    assert app.tabs.children is boxes or app.tabs.children == boxes    # the browser keeps its views
    assert app.tabs.selected_index == 1


def test_a_rig_chosen_on_the_ik_tab_opens_with_its_ik_tab_built_only(app):
    app.tabs.selected_index = 2
    old_ik = app.ik
    app.rig_select.value = "desk-lamp"
    assert app.tabs.selected_index == 2 and set(app.rig_tabs.built) == {2, 3}
    assert app.tabs.children[2].children == (app.rig_tabs.built[2],) and app.ik is not old_ik
    assert old_ik.view.renderer.comm is None                             # the old one closed


def test_the_ik_hint_names_the_targets_by_their_blue_ring():
    assert "blue ring" in HINT and "blue target" not in HINT


def test_the_other_tabs_are_built_once_the_browser_has_drawn_the_shown_one(app):
    assert set(app.rig_tabs.built) == {0, 3}          # no browser yet: nothing said it drew
    app.rig_tabs.built[0].view.pose_sink.ready = True   # what the Pose view's JavaScript says
    assert set(app.rig_tabs.built) == {0, 1, 2, 3}
    assert [box.children[0] for box in app.tabs.children] == [app.pose, app.keyframes, app.ik, app.race]
    assert app.tabs.selected_index == 0


def test_a_rig_chosen_before_the_browser_drew_builds_nothing_more_for_the_old_one(app):
    old_tabs, old_sink = app.rig_tabs, app.rig_tabs.built[0].view.pose_sink
    app.rig_select.value = "desk-lamp"
    old_sink.ready = True                              # late news from the old picture
    assert set(old_tabs.built) == {0, 3}
    assert set(app.rig_tabs.built) == {0, 3}
