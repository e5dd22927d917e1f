"""endopipe: finite-element bendotensegrity models of endothelial cells.

Importing the package is cheap on purpose (no gmsh, no solver): the modules are imported
where they are used.
"""
__version__ = "0.1.0"
