"""MEIA: the Multimodal Embodied Interactive Agent in a simulated cafe.

Importing the package is cheap: PyBullet, Open3D, torch and the OpenAI SDK are
imported only by the modules that need them.
"""

__version__ = "0.1.0"
