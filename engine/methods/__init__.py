"""Modal methods. Each takes a :class:`engine.system.PeriodicSystem` and returns a
:class:`engine.modal.ModalResult`; :mod:`engine.analysis` holds the registry."""
