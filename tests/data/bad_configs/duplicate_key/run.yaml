# a key given twice (issue 26: duplicate keys in config files were accepted)
time_base: 20.0
time_per_metre: 15.0
time_base: 30.0
