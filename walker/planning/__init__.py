"""Pure-numpy walking pattern generation: footsteps, ZMP reference, cart-table, swing.

Nothing in this package imports MuJoCo.
"""
