"""Running a model: ``simulate`` for a joint (``joint``) and a robot (``robot``), the dispatch
between them, long runs (memory, streamed logs, progress, Ctrl-C), the sampled loop's damping
and the test-bed plant."""
