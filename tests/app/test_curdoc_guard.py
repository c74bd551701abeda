"""app.curdoc_guard: Bokeh's current document is restored after a callback that raises."""
import pytest
from bokeh.document import Document
from bokeh.document.callbacks import invoke_with_curdoc
from bokeh.io import curdoc

from app.curdoc_guard import install, patch_curdoc


@pytest.fixture(autouse=True)
def guarded():
    install()


def _fail():
    raise ValueError("a failing session callback")


def test_a_failing_callback_leaves_the_current_document_as_it_was():
    before = curdoc()
    session_doc = Document()
    with pytest.raises(ValueError, match="failing session callback"):
        invoke_with_curdoc(session_doc, _fail)  # how Bokeh runs every session and change callback
    assert curdoc() is before
    assert curdoc() is not session_doc


def test_the_patched_document_is_current_inside_and_nested_blocks_unwind():
    before, outer, inner = curdoc(), Document(), Document()
    with patch_curdoc(outer):
        assert curdoc() is outer
        with pytest.raises(ValueError):
            with patch_curdoc(inner):
                assert curdoc() is inner
                _fail()
        assert curdoc() is outer
    assert curdoc() is before


def test_handlers_that_imported_it_by_name_use_the_guarded_version():
    import bokeh.application.handlers.code as code_handler
    import bokeh.io.doc as bokeh_doc
    import panel.io.handlers as panel_handlers
    assert bokeh_doc.patch_curdoc is patch_curdoc
    assert code_handler.patch_curdoc is patch_curdoc
    assert panel_handlers.patch_curdoc is patch_curdoc
