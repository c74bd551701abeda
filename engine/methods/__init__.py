"""Modal methods. Each takes a :class:`engine.core.system.PeriodicSystem` and returns a
:class:`engine.modal.results.ModalResult`; :mod:`engine.methods.registry` holds the registry."""
