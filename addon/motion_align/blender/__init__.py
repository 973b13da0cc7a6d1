"""The only part of motion_align that touches bpy data: sampling armatures, reading and writing
F-curves, and the jobs the operators run. No user interface here, no math beyond bookkeeping."""
