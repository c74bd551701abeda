"""A job runner for app-state tests that records the submitted jobs instead of running them."""


class RecordingRunner:
    """Stands in for :class:`app.runners.ProcessRunner`: ``submit`` keeps ``(kind, job, on_done)``
    in ``jobs`` and never calls back, so a test sees what the page would compute."""

    def __init__(self):
        self.jobs = []

    def submit(self, kind, job, on_done, on_progress=None):
        self.jobs.append((kind, job, on_done))

    def shutdown(self):
        pass

    def kinds(self):
        """The kinds of the submitted jobs, in order."""
        return [k for k, _, _ in self.jobs]
