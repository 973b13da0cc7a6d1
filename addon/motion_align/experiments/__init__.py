"""The paper's experiments (Table 1, Figures 1, 3, 4) and the demo, on the core's API."""
