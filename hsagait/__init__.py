"""hsagait: automated gait generation for the HSABot soft quadruped."""

__version__ = "0.1.0"
