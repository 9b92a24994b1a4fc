"""The generic MRAC blocks (layer 2).

Reference models, the adaptive law and its family (indirect, MIT rule,
L1, concurrent learning), uncertainty features, robust modifications,
gains as states and the discretisation of a law: factories that return
plain python-control systems built on the equations of
`mrac_control.kernel`. They use the design tools of
`mrac_control.design` and run no simulation. The public names are
re-exported by `mrac_control`.
"""

__all__ = []
