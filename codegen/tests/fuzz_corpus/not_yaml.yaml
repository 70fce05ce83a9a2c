This is not a robot: it is prose, with: colons, a tab	here,
  - a dangling [ bracket, { a brace and "an unterminated quote
@ and a reserved indicator
