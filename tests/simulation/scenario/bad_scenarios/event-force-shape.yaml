events:
  - {start: 1, end: 4, force: [1, 0], point: com}
