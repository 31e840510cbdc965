# NI PCI-6251 wiring of the rig (thesis 5.4, Table 5.5). Channel names are NI-DAQmx's.
device: Dev1
ai_channels: [ai0, ai1, ai2, ai3, ai4, ai5, ai6, ai7]   # pressure 0..3, then draw-wire 0..3
ai_terminal: RSE                                        # RSE | NRSE | DIFF
ai_range: 10.0                                          # +-10 V
do_lines: [port0/line0, port0/line1, port0/line2, port0/line3,   # supply valves 0..3
           port0/line4, port0/line5, port0/line6, port0/line7]   # discharge valves 0..3
heartbeat_line: ''            # a spare DO line toggled every sample, for a hardware dead-man
                              # (e.g. port1/line0; docs/how-to/rig-bringup.md section 7)
hardware_watchdog: 0.0        # [s] DAQmx DO watchdog: 0 on the PCI-6251 (M series has none)
