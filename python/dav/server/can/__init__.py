"""The CAN side of Dav (thesis 2.6.1): the ACUs' message layout (a DBC file), simulated ACUs
servoing the body model at 1 kHz, and the CANPC gateway between UDP and the four buses."""
