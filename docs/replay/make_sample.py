"""Writes apolloscape-sample.txt: synthetic traffic in the ApolloScape trajectory
layout (frame_id object_id object_type position_x position_y position_z
object_length object_width object_height heading; metres, radians, 2 frames per
second). Nine vehicles on three lanes of a road heading 30 degrees north of east,
one pedestrian; from 30 s vehicle 5 weaves inside its lane and brakes and speeds up.
Not recorded data: a small, deterministic file in the layout, for docs/replay.md."""
import math

HEADING = math.radians(30.0)
FRAMES = 121  # 60 s at 2 frames per second
rows = []
for frame in range(FRAMES):
    t = frame * 0.5
    for vid in range(1, 10):
        lane = vid % 3
        big = vid == 7
        speed = 12.0 + 0.4 * vid
        along = 20.0 * vid + speed * t
        across = 3.5 * lane + 0.05 * math.sin(0.8 * t + vid)
        if vid == 5 and t >= 30.0:
            across += 1.2 * math.sin(1.3 * (t - 30.0))
            along += 3.0 * math.sin(0.7 * (t - 30.0))
        x = along * math.cos(HEADING) - across * math.sin(HEADING)
        y = along * math.sin(HEADING) + across * math.cos(HEADING)
        length, width, height = (9.5, 2.5, 3.2) if big else (4.5, 1.8, 1.5)
        rows.append(f"{frame} {vid} {2 if big else 1} {x:.3f} {y:.3f} 0.000 {length} {width} {height} {HEADING:.4f}")
    px, py = 30.0 + 0.6 * t, -8.0 + 0.2 * t
    rows.append(f"{frame} 20 3 {px:.3f} {py:.3f} 0.000 0.5 0.5 1.7 0.3218")
with open("apolloscape-sample.txt", "w") as f:
    f.write("\n".join(rows) + "\n")
