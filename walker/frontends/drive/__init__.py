"""``walker drive``: walk the robot live from the keyboard or a gamepad.

The package is layered so that everything but the window runs without a display:

* :mod:`.events`: the input as timed :class:`~.events.DriveEvent` records (a key, a
  button, an axis) from a source: the viewer's key callback, a gamepad, or a script;
* :mod:`.bindings`: which key or button does what (the one table ``--help`` and the
  on-screen help print);
* :mod:`.controls`: events to the joystick command (sx, sy, sθ) within the robot's
  reach, and to pushes, pause and reset;
* :mod:`.gamepad`: a gamepad over the Linux input device (``evdev``, optional);
* :mod:`.recorder`: the drive's commands and pushes as a scenario file;
* :mod:`.session`: the headless core, events in, control periods, log and record out;
* :mod:`.overlay` and :mod:`.viewer`: what the MuJoCo viewer draws, and the wall-clock
  pacing.
"""
