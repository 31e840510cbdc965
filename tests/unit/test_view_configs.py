"""The shipped viewer configurations name what the view node serves: the Foxglove layout's
plotted paths are fields of its channels, the RViz config's topics are the graph's."""

from __future__ import annotations

import json
import re

import yaml

from tensegrity_control.nodes import view_node
from tensegrity_msgs.msg import ControllerState, StructureState


def _records() -> dict[str, dict]:
    """One record of each JSON channel, from a 4-muscle, 3-DOF sample."""
    state = StructureState(
        muscle_pressure=[2e5] * 4,
        muscle_force=[100.0] * 4,
        muscle_displacement=[0.0] * 4,
        muscle_displacement_error=[float('nan')] * 4,
    )
    control = ControllerState(
        position_demand=[0.0] * 3,
        position_feedback=[0.0] * 3,
        force_demand=[200.0],
        force_feedback=[199.0],
        u=[0] * 4,
    )
    return {
        view_node.MUSCLES_CHANNEL: view_node.muscles_record(state),
        view_node.CONTROLLER_CHANNEL: view_node.controller_record(control),
    }


def test_every_plotted_path_is_a_field_the_view_node_serves(repo):
    layout = json.loads((repo / 'config/foxglove/tensegrity_layout.json').read_text())
    records = _records()
    paths = [p['value'] for panel in layout['configById'].values() for p in panel.get('paths', [])]
    assert len(paths) >= 14
    for path in paths:
        topic, field, index = re.fullmatch(r'(/[\w/]+)\.(\w+)\[(\d+)\]', path).groups()
        assert field in records[topic], path
        assert int(index) < len(records[topic][field]), path
    scene = layout['configById']['3D!structure']['topics']
    assert list(scene) == [view_node.SCENE_CHANNEL]
    assert records[view_node.MUSCLES_CHANNEL]['displacement_error_m'] == [None] * 4  # NaN: null


def test_the_rviz_config_shows_the_view_nodes_markers(repo):
    rviz = yaml.safe_load((repo / 'config/rviz/tensegrity.rviz').read_text())
    displays = rviz['Visualization Manager']['Displays']
    topics = {d['Topic']['Value']: d['Topic'] for d in displays if 'Topic' in d}
    shown = topics[f'/tensegrity/{view_node.MARKERS_TOPIC}']
    assert shown['Durability Policy'] == 'Volatile' and shown['Reliability Policy'] == 'Reliable'
    # The form-finding service latches its result: the display must ask for it.
    assert topics['/tensegrity/form_find/markers']['Durability Policy'] == 'Transient Local'
    assert rviz['Visualization Manager']['Global Options']['Fixed Frame'] == 'world'
