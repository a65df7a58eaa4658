"""Drop repeated inline scripts from every page (sphinx-thebe and sphinx-togglebutton add
theirs from ``env-before-read-docs``, which Sphinx 7.4 registers twice: the second
``const THEBE_JS_URL`` is a SyntaxError in the browser console)."""


def _dedupe(app, pagename, templatename, context, doctree):
    seen, kept = set(), []
    for js in context.get("script_files", []):
        attributes = getattr(js, "attributes", {})
        key = (getattr(js, "filename", None) or "", repr(sorted(attributes.items())))
        if key not in seen:
            seen.add(key)
            kept.append(js)
    context["script_files"] = kept


def setup(app):
    app.connect("html-page-context", _dedupe, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}

