"""The paper's scenarios: one function per figure, built on the public API only."""
