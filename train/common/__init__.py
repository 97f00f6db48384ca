"""The library the scripts in ``train/`` share, for any registered environment.

- ``config``: the training configuration (``configs/ppo.yaml``'s sections), type- and
  range-checked
- ``seeds``: every environment's seed from ``SeedSequence(run seed)``; ``--seeds`` lists
- ``callbacks``: the task's metrics beside SB3's; the best model's statistics
- ``training``: the model and its environments, the run folder, training that keeps what it
  learned
- ``scenarios``: the held-out set and the envelope of falls
- ``runner``: playing the agents on a set of falls
- ``metrics``: the statistics of an evaluation (per agent, between two agents)
- ``reports``: its Markdown tables and CSV files
- ``plots``: its figures and the GIF
- ``evaluation``: the two evaluations, every input checked first
"""
