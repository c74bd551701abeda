"""The page address holds the page's settings (shareable links): :func:`sync_url`."""
from __future__ import annotations

from .state import AppState

__all__ = ["sync_url"]


def sync_url(location, state: AppState):
    """Keep the page settings and the current model's settings in the page address (shareable
    links): ``?model=flapwise&rotor_speed_rpm=12&blade_stiffness_factors_1=1.1``. Only the
    current model's settings are in it; switching models swaps them."""
    named_method = location.query_params.get("method")  # a link naming the method: the user's choice
    location.sync(state, {name: name for name in AppState.SETTINGS})
    if named_method:
        state.method_chosen = True
        if state.method != named_method and named_method in state.entry.methods:
            # the link's model reset the method to the model's default when the method itself was
            # already the link's (no change, so not applied with the model)
            state.method = named_method
    synced = []

    def follow(*events):
        if synced:
            location.unsync(synced.pop())
        current = state.current
        if current is not None:
            location.sync(current, {name: name for name in current.setting_names()})
            synced.append(current)

    follow()
    state.param.watch(follow, "model")
