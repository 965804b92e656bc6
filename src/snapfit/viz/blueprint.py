"""Default viewer layouts: one time-series view per modality for trials, 3D + plots for episodes."""

from __future__ import annotations

import rerun.blueprint as rrb

from snapfit.dataset.schema import MODALITIES, Channel
from snapfit.viz.rrd import TIMELINE

# The paper's Table III modalities first, in the schema's order; joint position
# (recorded, not benchmarked) last.
VIEW_ORDER = (*(m for m in MODALITIES if m != "joint_position"), "joint_position")


def modality_title(modality: str, channels: list[Channel]) -> str:
    units = sorted({c.unit for c in channels if c.modality == modality})
    return f"{modality.replace('_', ' ')} [{', '.join(units)}]"


def modality_views(channels: list[Channel]) -> list[rrb.TimeSeriesView]:
    present = {c.modality for c in channels}
    return [
        rrb.TimeSeriesView(origin=f"/signals/{m}", name=modality_title(m, channels))
        for m in VIEW_ORDER
        if m in present
    ]


def trial_blueprint(
    channels: list[Channel], with_detector: bool = False, several: bool = False
) -> rrb.Blueprint:
    """Signals grid on the left; metadata and the event log on the right.

    With ``several`` trials the left panel stays open: its recording list is the
    trial selector (each trial is its own recording).
    """
    views = modality_views(channels)
    grid = rrb.Grid(*views, grid_columns=2, name="signals")
    left: rrb.Container | rrb.View = grid
    if with_detector:
        detector = rrb.TimeSeriesView(
            origin="/detector", name="detector p(snap), threshold, events vs ground truth"
        )
        left = rrb.Vertical(detector, grid, row_shares=[1, 3])
    right = rrb.Vertical(
        rrb.TextDocumentView(origin="/meta", name="trial metadata"),
        rrb.TextLogView(origin="/events", name="events"),
        row_shares=[3, 2],
    )
    return rrb.Blueprint(
        rrb.Horizontal(left, right, column_shares=[3, 1]),
        rrb.TimePanel(timeline=TIMELINE, state="expanded"),
        rrb.BlueprintPanel(state="expanded" if several else "collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        auto_views=False,
    )


def episode_blueprint(with_series: bool = False) -> rrb.Blueprint:
    """Both arms and the parts in 3D beside force, stiffness and phase plots."""
    views: list[rrb.View] = [
        rrb.TimeSeriesView(origin="/plots/contact_force", name="contact force [N]"),
        rrb.TimeSeriesView(origin="/plots/stiffness", name="insertion stiffness K(t) [N/m]"),
        rrb.TimeSeriesView(origin="/plots/phase", name="phases z_1, z_2"),
    ]
    if with_series:
        views.append(rrb.TimeSeriesView(origin="/plots/series", name="episode series"))
    views.append(rrb.TextLogView(origin="/events", name="events"))
    right = rrb.Vertical(
        rrb.Vertical(*views),
        rrb.TextDocumentView(origin="/meta", name="episode"),
        row_shares=[4, 1],
    )
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="/world", name="bimanual cell"), right, column_shares=[3, 2]
        ),
        rrb.TimePanel(timeline=TIMELINE, state="expanded"),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        auto_views=False,
    )
