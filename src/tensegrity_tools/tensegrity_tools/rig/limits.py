"""The rig's limits and constants, once, with their sources (no ROS, no numpy).

Every package imports them from here: the DAQ's interlocks, the simulated plant, the
controller's defaults, the kinematics' planning limits and the shipped parameter files
(``tests/unit/test_rig_limits.py`` fails if a literal copy of one appears elsewhere in
the product, or if a shipped file disagrees).

They describe the thesis's rig (two cells, four Festo DMSP-20-290 muscles, thesis ch. 5);
another structure's muscles and limits come in through the nodes' parameters and the
structure file, with these as the defaults.
"""

from __future__ import annotations

__all__ = [
    'MUSCLE_NOMINAL_LENGTH',
    'MAX_DISPLACEMENT',
    'MID_STROKE_LENGTH',
    'MUSCLE_RATED_PRESSURE',
    'PRESSURE_LIMIT',
    'SUPPLY_PRESSURE',
    'NODE_FAILURE_FORCE',
    'FORCE_LIMIT',
    'FORCE_LIMIT_MAX',
    'SAMPLE_PERIOD',
    'SAMPLE_RATE',
    'COMMAND_WATCHDOG',
    'COMMAND_LATENCY',
    'VALVE_MAX_FREQUENCY',
    'PLAUSIBLE_DISPLACEMENT',
    'STATUS_OK',
    'STATUS_UNDER_RANGE',
    'STATUS_OVER_RANGE',
    'STATUS_INVALID',
]

# --- the muscles: Festo DMSP-20-290 (thesis Table 5.1, section 5.3) ---------------------------
#: Muscle nominal (unpressurised, unloaded) length [m] (Table 5.1).
MUSCLE_NOMINAL_LENGTH = 0.290
#: Usable travel each way from mid-stroke: 12.5 % of the nominal length (5.3) [m].
MAX_DISPLACEMENT = 0.125 * MUSCLE_NOMINAL_LENGTH
#: Each muscle's zero: its mid-stroke length, at 12.5 % contraction (5.3) [m].
MID_STROKE_LENGTH = MUSCLE_NOMINAL_LENGTH - MAX_DISPLACEMENT
#: The muscle's rated operating pressure, gauge [Pa] (6 bar, Table 5.1): no limit above it.
MUSCLE_RATED_PRESSURE = 6.0e5
#: The pressure limit the controller, the kinematics and the DAQ's interlock share,
#: gauge [Pa]: the rating (a supply valve never opens above it).
PRESSURE_LIMIT = MUSCLE_RATED_PRESSURE
#: The supply, gauge [Pa]: 7 bar absolute (5.2.1).
SUPPLY_PRESSURE = 6.0e5

# --- the structure ----------------------------------------------------------------------------
#: The tension at which the rig's node delaminated (5.5.1) [N].
NODE_FAILURE_FORCE = 780.0
#: The working force limit [N]: above it a muscle's supply valve never opens, and the
#: inverse kinematics plans no pose that needs more (the controller's ``force_limit``).
FORCE_LIMIT = 450.0
#: The largest force limit a user may set: 10 % below the node's failure [N].
FORCE_LIMIT_MAX = 0.9 * NODE_FAILURE_FORCE

# --- the loop: xPC target and NI PCI-6251 (5.2.4) ---------------------------------------------
#: Sample period [s]: 10 ms (5.2.4).
SAMPLE_PERIOD = 0.01
#: Sample rate [Hz].
SAMPLE_RATE = 1.0 / SAMPLE_PERIOD
#: A valve command older than this holds every valve [s]: five samples.
COMMAND_WATCHDOG = 5 * SAMPLE_PERIOD
#: Feedback older than this many sample periods is stale: the controller holds on it, and a
#: node that falls this far behind supersedes its queued samples (30 ms at 100 Hz).
STALE_SAMPLES = 3
#: Sample -> valve write of the default graph [s], with the DAQ writing each command on
#: arrival: the force lookup's and the controller's compute and two DDS hops (measured:
#: ``bench/daq_write_timing.py``, fake board, 100 Hz, p50 2.1 ms, the write itself 0.02 ms).
#: The plant in lockstep and the offline scenarios switch the valves this long after the
#: sample they answer; the thesis's xPC target wrote in the sample it read, under 1 ms.
COMMAND_LATENCY = 2.0e-3
#: The valves' maximum switching frequency (SMC V114A / V124A, Table 5.2) [Hz].
VALVE_MAX_FREQUENCY = 20.0

# --- the sensors (5.2.4, Table 5.5) -----------------------------------------------------------
#: Displacements a working draw-wire sensor can read: the stroke plus 8.75 mm of margin
#: (a slipped or broken wire reads 125 mm of contraction) [m].
PLAUSIBLE_DISPLACEMENT = (-0.045, 0.045)
#: Channel status codes of ``tensegrity_msgs/MuscleSensors`` (checked against it by test).
STATUS_OK = 0
#: Voltage below the sensor's range (a broken wire, a dead sensor).
STATUS_UNDER_RANGE = 1
#: Voltage above the sensor's range (or a displacement outside the plausible one).
STATUS_OVER_RANGE = 2
#: Not a number, unreadable, or found implausible (a pressure that does not rise).
STATUS_INVALID = 3
