"""SRS 7-DOF arms (KUKA LBR iiwa): singularity separation with the arm angle (singav's own
extension of the paper's method; docs/srs.md).
"""
