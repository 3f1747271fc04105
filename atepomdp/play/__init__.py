"""Play the person: a browser page where a real person works beside a robot, recorded.

`session` steps the simulation's own episode with a `Participant` as the person;
`server` serves the page (`static/play.html`) and the session on loopback; `record`
writes and reads the recordings (one JSON line per finished episode) and replays them;
`observed` turns recordings into the paths people took per (perspective, task) and back
into behaviours the ATE models are built from.
"""

from __future__ import annotations
