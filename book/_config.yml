title: "ams: adaptive magnetic springs, reproduced"
author: the ams developers
copyright: "2026"
only_build_toc_files: true
exclude_patterns: [_build, "**.ipynb_checkpoints", README.md]

execute:
  execute_notebooks: cache     # re-execute a chapter only when its source changed
  timeout: 600
  allow_errors: false

bibtex_bibfiles:
  - references.bib

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  home_page_in_navbar: true

launch_buttons:
  notebook_interface: classic
  binderhub_url: ""
  colab_url: ""
  thebe: false

parse:
  myst_enable_extensions:
    - amsmath
    - dollarmath
    - colon_fence

sphinx:
  extra_extensions:
    - sphinx.ext.autodoc
  local_extensions:
    notebook_line: _ext   # every chapter page links its .ipynb (book/_ext/notebook_line.py)
  config:
    # the default extensions without sphinx_thebe and intersphinx (unused)
    extensions: [sphinx_togglebutton, sphinx_copybutton, myst_nb, jupyter_book,
                 sphinx_comments, sphinx_external_toc, sphinx_design, sphinx_book_theme,
                 sphinx.ext.autodoc,
                 sphinxcontrib.bibtex, notebook_line]
    html_context:
      default_mode: light
    autodoc_typehints: none
    autodoc_member_order: bysource
    add_module_names: false
    nb_execution_raise_on_error: true
    nb_output_stderr: warn        # a chapter that writes to stderr fails the -W build
    nb_merge_streams: true
    nb_render_markdown_format: myst
    html_static_path: ["../.cache/book_static", "_assets"]   # MathJax bundle + fonts; CSS
    html_css_files: ["book.css"]
    mathjax_path: mathjax/tex-chtml.js
    numfig: true
    numfig_format: {figure: "Figure %s", table: "Table %s", code-block: "Listing %s", section: "Section %s"}
    html_show_copyright: false
    suppress_warnings: ["mystnb.unknown_mime_type"]
