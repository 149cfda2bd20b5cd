# PAPL: the full method (paper Sec. IV).  Inherits every key from base.yaml.
inherit: base.yaml

rewards:
  scales:
    termination: -6.0        # r11's termination event (Table III); the rest of the table: issue 3
