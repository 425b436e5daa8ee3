# expect: exit=2 line=4 key=
# exobstacles:
  - cκκκκκobstacles:
  , -12.149], radius: 1.843}κκκκκκ 2]]
