format: jb-book
root: intro
chapters:
  - file: springs
  - file: fourier
  - file: api
