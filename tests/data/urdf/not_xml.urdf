<!-- expect: Parse parse -->
<robot name="bad"><link name="BASE">
