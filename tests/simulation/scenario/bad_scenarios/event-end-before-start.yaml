events:
  - {start: 5, end: 4, force: [1, 0, 0]}
