-- header
ROCK -- not the keyword
ROCKTAB -- metric
  200 0.95 0.7 -- row
  300 1 1
  400 1.01 1.2 /
