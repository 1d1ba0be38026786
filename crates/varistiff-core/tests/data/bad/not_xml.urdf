<robot name='bad'><link name='base'>
  this is not closed
