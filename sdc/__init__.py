"""The ``sdc`` command-line program: thin shells over solver/, robot_bridge/, server/ and console/."""
