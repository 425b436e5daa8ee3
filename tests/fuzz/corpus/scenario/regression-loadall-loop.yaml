# exobstacles:
  - cκκκκκobstacles:
  , -12.149], radius: 1.843}κκκκκκ 2]]
