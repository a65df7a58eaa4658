# Jupyter Book 1.0.4 configuration for the npqft book.
# The notebooks are executed by papermill into book/chapters/ (see `npqft book`);
# the book build itself never executes code.
title: "npqft — Nonparametric QFT, the executable thesis"
author: "npqft developers, after A. Abass (2011)"
copyright: "2026"
only_build_toc_files: true
exclude_patterns: ["_build", "**.ipynb_checkpoints", "chapters/*/figures/**"]

execute:
  execute_notebooks: "off"
  raise_on_error: true
  stderr_output: warn
  allow_errors: false

bibtex_bibfiles:
  - references.bib

parse:
  myst_enable_extensions:
    - dollarmath
    - amsmath
    - colon_fence

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  use_multitoc_numbering: false
  home_page_in_navbar: true
  baseurl: ""
  analytics: {}
  google_analytics_id: ""

launch_buttons:
  notebook_interface: classic
  binderhub_url: ""
  jupyterhub_url: ""
  thebe: false
  colab_url: ""
  deepnote_url: ""

sphinx:
  extra_extensions:
    - sphinx-mathjax-offline
  # drops the inline scripts Sphinx 7.4 registers twice (a console SyntaxError otherwise)
  local_extensions:
    npqft_dedupe_js: _ext
  config:
    # no "Got invalid theme mode" console error
    html_context:
      default_mode: light
    # citations: the in-text form and the bibliography use the same label ([Aba11] in the
    # text links to [Aba11] in the list); author-year text needs a pybtex label style that
    # pybtex does not ship (its label styles are alpha and number)
    bibtex_reference_style: label
    bibtex_default_style: alpha
    # Markdown outputs (comparison tables, "Compared with the thesis" sentences) are parsed
    # as MyST, so their $...$ math is typeset like the Markdown cells'
    nb_render_markdown_format: myst
    # cells tagged hide-input / hide-output / remove-input / remove-output / remove-cell
    # are honoured by myst-nb by default (no setting needed)
    nb_merge_streams: false
    html_show_sourcelink: false
    intersphinx_mapping: {}
    suppress_warnings: ["myst.domains"]
