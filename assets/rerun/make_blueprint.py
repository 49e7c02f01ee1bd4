"""Writes toponav.rbl: a Rerun blueprint (view layout) for recordings of
`toponav run --rerun` (application id `toponav`): the world and the
agent's map in 3D, the camera with its detections, the reward terms and
the decision log. The viewer follows the recording to its end.

    pip install rerun-sdk==0.36.3
    python assets/rerun/make_blueprint.py          # -> assets/rerun/toponav.rbl
    rerun episode.rrd assets/rerun/toponav.rbl
"""
import os

import rerun.blueprint as rrb

HERE = os.path.dirname(os.path.abspath(__file__))

blueprint = rrb.Blueprint(
    rrb.Horizontal(
        rrb.Spatial3DView(
            name="world and map",
            origin="/world",
            # Above and south of a 20 m arena ([0, 20] m, as `toponav run`
            # builds them), looking at its centre; double-click the view
            # to fit another size.
            eye_controls=rrb.EyeControls3D(
                position=[10.0, -6.0, 20.0], look_target=[10.0, 10.0, 0.0], eye_up=[0.0, 0.0, 1.0]
            ),
        ),
        rrb.Vertical(
            rrb.Spatial2DView(name="camera", origin="/camera/image"),
            rrb.TimeSeriesView(name="reward terms (per step)", origin="/reward"),
            rrb.TextLogView(name="decisions and events", origin="/log"),
            row_shares=[2, 2, 1],
        ),
        column_shares=[3, 2],
    ),
    rrb.TimePanel(timeline="sim_time", play_state="following", state="collapsed"),
    rrb.BlueprintPanel(state="collapsed"),
    rrb.SelectionPanel(state="collapsed"),
    collapse_panels=True,
)

if __name__ == "__main__":
    out = os.path.join(HERE, "toponav.rbl")
    blueprint.save("toponav", out)
    print("wrote", out)
