# expect: exit=2 line=1 key=
